; A domain the project's own code never saw: three carriers and a door opener, the robot
; parameter ?agent (not the first parameter of every operator).
(define (domain courier)
  (:requirements :strips :typing :durative-actions)
  (:types carrier opener - robot
          robot package waypoint door)
  (:predicates (at ?r - robot ?w - waypoint)
               (pkg_at ?p - package ?w - waypoint)
               (holding ?c - carrier ?p - package)
               (free ?c - carrier)
               (link ?a ?b - waypoint)
               (door_link ?d - door ?a ?b - waypoint)
               (switch ?d - door ?w - waypoint)
               (open ?d - door))
  (:durative-action move
    :parameters (?agent - robot ?from ?to - waypoint)
    :duration (= ?duration 10)
    :condition (and (at start (at ?agent ?from)) (over all (link ?from ?to)))
    :effect (and (at start (not (at ?agent ?from))) (at end (at ?agent ?to))))
  (:durative-action move_through
    :parameters (?d - door ?agent - carrier ?from ?to - waypoint)
    :duration (= ?duration 6)
    :condition (and (at start (at ?agent ?from)) (over all (door_link ?d ?from ?to))
                    (over all (open ?d)))
    :effect (and (at start (not (at ?agent ?from))) (at end (at ?agent ?to))))
  (:durative-action pick
    :parameters (?p - package ?agent - carrier ?w - waypoint)
    :duration (= ?duration 3)
    :condition (and (at start (pkg_at ?p ?w)) (at start (free ?agent)) (over all (at ?agent ?w)))
    :effect (and (at start (not (pkg_at ?p ?w))) (at start (not (free ?agent)))
                 (at end (holding ?agent ?p))))
  (:durative-action drop
    :parameters (?p - package ?agent - carrier ?w - waypoint)
    :duration (= ?duration 3)
    :condition (and (at start (holding ?agent ?p)) (over all (at ?agent ?w)))
    :effect (and (at start (not (holding ?agent ?p))) (at end (pkg_at ?p ?w))
                 (at end (free ?agent))))
  (:durative-action open_door
    :parameters (?d - door ?agent - opener ?w - waypoint)
    :duration (= ?duration 4)
    :condition (and (over all (at ?agent ?w)) (at start (switch ?d ?w)))
    :effect (at end (open ?d))))
