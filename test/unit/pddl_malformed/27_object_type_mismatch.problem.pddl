(define (problem p) (:domain turtlebot_doors)
  (:objects wp1 - waypoint robot1 - robot)
  (:init (robot_at wp1 robot1))
  (:goal (and)))
