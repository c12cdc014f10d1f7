(define (domain turtlebot_doors)
  (:requirements :strips :typing)
  (:types waypoint robot - object
          turtlebot - robt)
  (:predicates (robot_at ?v - robot ?wp - waypoint)))
