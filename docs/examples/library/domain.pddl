; A library: librarians (robot parameter ?agent) roll between nooks along walkways, grab a book
; where they stand and shelve it elsewhere; a book's weight (a function the scenario's init sets)
; lengthens grabbing it. None of the doors domain's names: the scenario tool reads the drive
; (roll), the location predicate (stands), the connectivity predicate (walkway) and the distance
; function (metres) from the operators.
(define (domain library)
  (:requirements :strips :typing :fluents :durative-actions)
  (:types nook librarian book)
  (:predicates
    (stands ?agent - librarian ?n - nook)
    (walkway ?a ?b - nook)
    (book_in ?b - book ?n - nook)
    (held ?agent - librarian ?b - book)
    (hands_empty ?agent - librarian))
  (:functions
    (metres ?a ?b - nook)
    (weight ?b - book))

  (:durative-action roll
    :parameters (?agent - librarian ?a ?b - nook)
    :duration (= ?duration (* 3 (metres ?a ?b)))
    :condition (and
      (at start (stands ?agent ?a))
      (over all (walkway ?a ?b)))
    :effect (and
      (at start (not (stands ?agent ?a)))
      (at end (stands ?agent ?b))))

  (:durative-action grab
    :parameters (?agent - librarian ?b - book ?n - nook)
    :duration (= ?duration (+ 1 (weight ?b)))
    :condition (and
      (over all (stands ?agent ?n))
      (at start (book_in ?b ?n))
      (at start (hands_empty ?agent)))
    :effect (and
      (at start (not (book_in ?b ?n)))
      (at start (not (hands_empty ?agent)))
      (at end (held ?agent ?b))))

  (:durative-action shelve
    :parameters (?agent - librarian ?b - book ?n - nook)
    :duration (= ?duration 2)
    :condition (and
      (over all (stands ?agent ?n))
      (at start (held ?agent ?b)))
    :effect (and
      (at start (not (held ?agent ?b)))
      (at end (book_in ?b ?n))
      (at end (hands_empty ?agent))))
)
