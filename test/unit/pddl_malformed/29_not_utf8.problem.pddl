(define (problem p) (:domain turtlebot_doors)
  (:objects wp1 - waypoint robot1 - robot)
  (:init (robot_at robot1 wp1)) ; Ã(
  (:goal (and)))
