(define (problem p) (:domain doors)
  (:objects wp1 - waypoint) (:init) (:goal (and)))
