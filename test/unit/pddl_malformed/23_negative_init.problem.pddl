(define (problem p) (:domain turtlebot_doors)
  (:objects d1 - door)
  (:init (not (open d1)))
  (:goal (and)))
