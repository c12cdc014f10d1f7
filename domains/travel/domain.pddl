; D0 - travel with fuel (planner sanity check).
(define (domain travel)
  (:requirements :strips :typing :fluents :durative-actions)
  (:types waypoint robot)
  (:predicates
    (robot_at ?v - robot ?wp - waypoint)
    (visited ?wp - waypoint)
    (connected ?from ?to - waypoint))
  (:functions
    (fuel-level ?v - robot)
    (fuel-required ?from ?to - waypoint)
    (total-fuel-used))

  (:durative-action goto_waypoint
    :parameters (?v - robot ?from ?to - waypoint)
    :duration (= ?duration 60)
    :condition (and
      (at start (robot_at ?v ?from))
      (at start (>= (fuel-level ?v) (fuel-required ?from ?to)))
      (over all (connected ?from ?to)))
    :effect (and
      (at start (not (robot_at ?v ?from)))
      (at end (robot_at ?v ?to))
      (at end (visited ?to))
      (at end (decrease (fuel-level ?v) (fuel-required ?from ?to)))
      (at end (increase (total-fuel-used) (fuel-required ?from ?to)))))
)
