(define (problem p) (:domain turtlebot_doors)
  (:objects wp1 - waypoint wp1 - robot) (:init) (:goal (and)))
