; A user's own durative domain: robots of type bot named ?r, places, a gate; a drive called move
; whose duration is twice the place-to-place distance (dist), and a gate a porter pushes open or
; pulls shut from a switch place. No name of the doors domain (robot, robot_at, connected,
; goto_waypoint, ?v) appears: the scenario tool reads them from the operators.
(define (domain clinic)
  (:requirements :strips :typing :fluents :durative-actions)
  (:types place bot gate)
  (:predicates
    (at_bot ?r - bot ?p - place)
    (link ?a ?b - place)
    (opened ?g - gate)
    (shut ?g - gate)
    (opens_from ?g - gate ?s ?a ?b - place)
    (shuts_from ?g - gate ?s ?a ?b - place))
  (:functions
    (dist ?a ?b - place))

  (:durative-action move
    :parameters (?r - bot ?a ?b - place)
    :duration (= ?duration (* 2 (dist ?a ?b)))
    :condition (and
      (at start (at_bot ?r ?a))
      (over all (link ?a ?b)))
    :effect (and
      (at start (not (at_bot ?r ?a)))
      (at end (at_bot ?r ?b))))

  (:durative-action push_open
    :parameters (?r - bot ?g - gate ?s ?a ?b - place)
    :duration (= ?duration 4)
    :condition (and
      (at start (opens_from ?g ?s ?a ?b))
      (at start (at_bot ?r ?s))
      (at start (shut ?g)))
    :effect (and
      (at start (not (shut ?g)))
      (at end (link ?a ?b))
      (at end (link ?b ?a))
      (at end (opened ?g))))

  (:durative-action pull_shut
    :parameters (?r - bot ?g - gate ?s ?a ?b - place)
    :duration (= ?duration 4)
    :condition (and
      (at start (shuts_from ?g ?s ?a ?b))
      (at start (at_bot ?r ?s))
      (at start (opened ?g)))
    :effect (and
      (at start (not (opened ?g)))
      (at start (not (link ?a ?b)))
      (at start (not (link ?b ?a)))
      (at end (shut ?g))))
)
