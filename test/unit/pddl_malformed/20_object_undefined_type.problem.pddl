(define (problem p) (:domain turtlebot_doors)
  (:objects wp1 - waypont)
  (:init) (:goal (and)))
