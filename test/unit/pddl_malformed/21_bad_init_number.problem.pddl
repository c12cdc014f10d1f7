(define (problem p) (:domain turtlebot_doors)
  (:objects wp1 wp2 - waypoint)
  (:init (= (distance wp1 wp2) ten))
  (:goal (and)))
