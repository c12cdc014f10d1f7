; A depot of crates: carriers (robot parameter ?bot) travel between spots along lanes, lift a
; crate from the spot they are parked at and lower it at another. None of the doors domain's
; names: the scenario tool reads the drive (travel), the location predicate (parked), the
; connectivity predicate (lane) and the distance function (gap) from the operators.
(define (domain depot)
  (:requirements :strips :typing :fluents :durative-actions)
  (:types spot carrier crate)
  (:predicates
    (parked ?bot - carrier ?s - spot)
    (lane ?a ?b - spot)
    (crate_on ?c - crate ?s - spot)
    (carrying ?bot - carrier ?c - crate)
    (free ?bot - carrier))
  (:functions
    (gap ?a ?b - spot))

  (:durative-action travel
    :parameters (?bot - carrier ?a ?b - spot)
    :duration (= ?duration (* 3 (gap ?a ?b)))
    :condition (and
      (at start (parked ?bot ?a))
      (over all (lane ?a ?b)))
    :effect (and
      (at start (not (parked ?bot ?a)))
      (at end (parked ?bot ?b))))

  (:durative-action lift
    :parameters (?bot - carrier ?c - crate ?s - spot)
    :duration (= ?duration 2)
    :condition (and
      (over all (parked ?bot ?s))
      (at start (crate_on ?c ?s))
      (at start (free ?bot)))
    :effect (and
      (at start (not (crate_on ?c ?s)))
      (at start (not (free ?bot)))
      (at end (carrying ?bot ?c))))

  (:durative-action lower
    :parameters (?bot - carrier ?c - crate ?s - spot)
    :duration (= ?duration 2)
    :condition (and
      (over all (parked ?bot ?s))
      (at start (carrying ?bot ?c)))
    :effect (and
      (at start (not (carrying ?bot ?c)))
      (at end (crate_on ?c ?s))
      (at end (free ?bot))))
)
