(define (domain turtlebot_doors)
  (:requirements :strips :typing)
  ; café in Latin-1, not UTF-8
  (:types waypoint robot)
  (:predicates (robot_at ?v - robot ?wp - waypoint)))
