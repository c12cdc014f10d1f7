(define (problem p) (:domain turtlebot_doors)
  (:objects wp1 - waypoint) (:init) (:goal (and))
  (:metric minimise (total-time)))
