; D2 - two manipulators in the blocks world (dispatch ordering).
(define (domain blocks2)
  (:requirements :strips :typing :durative-actions)
  (:types robot box - object)
  (:predicates
    (free ?x - object)
    (hold ?r - robot ?b - box)
    (above ?b1 ?b2 - box)
    (namesa ?b - box))

  (:durative-action stack
    :parameters (?r - robot ?b1 ?b2 - box)
    :duration (= ?duration 4)
    :condition (and
      (at start (free ?b2))
      (at start (hold ?r ?b1)))
    :effect (and
      (at start (not (free ?b2)))
      (at end (not (hold ?r ?b1)))
      (at end (free ?r))
      (at end (free ?b1))
      (at end (above ?b1 ?b2))))

  (:durative-action unstack
    :parameters (?r - robot ?b1 ?b2 - box)
    :duration (= ?duration 4)
    :condition (and
      (at start (free ?b1))
      (at start (free ?r))
      (at start (above ?b1 ?b2)))
    :effect (and
      (at start (not (free ?r)))
      (at start (not (free ?b1)))
      (at end (hold ?r ?b1))
      (at end (free ?b2))))

  (:durative-action putdown
    :parameters (?r - robot ?b - box)
    :duration (= ?duration 4)
    :condition (at start (hold ?r ?b))
    :effect (and
      (at end (namesa ?b))
      (at end (free ?b))
      (at end (free ?r))
      (at end (not (hold ?r ?b)))))

  (:durative-action pickup
    :parameters (?r - robot ?b - box)
    :duration (= ?duration 4)
    :condition (and
      (at start (free ?r))
      (at start (free ?b))
      (at start (namesa ?b)))
    :effect (and
      (at start (not (free ?b)))
      (at start (not (free ?r)))
      (at start (not (namesa ?b)))
      (at end (hold ?r ?b))))
)
