; D1 - turtlebot doors (seed simulations 1 and 2).
(define (domain turtlebot_doors)
  (:requirements :strips :typing :fluents :durative-actions)
  (:types waypoint robot door)
  (:predicates
    (robot_at ?v - robot ?wp - waypoint)
    (connected ?from ?to - waypoint)
    (unlock ?d - door ?w ?from ?to - waypoint)
    (lock ?d - door ?w ?from ?to - waypoint)
    (open ?d - door)
    (close ?d - door)
    (visited ?wp - waypoint))
  (:functions
    (distance ?from ?to - waypoint))

  (:durative-action goto_waypoint
    :parameters (?v - robot ?from ?to - waypoint)
    :duration (= ?duration 10)
    :condition (and
      (at start (robot_at ?v ?from))
      (over all (connected ?from ?to)))
    :effect (and
      (at start (not (robot_at ?v ?from)))
      (at end (robot_at ?v ?to))
      (at end (visited ?to))))

  (:durative-action open_door
    :parameters (?v - robot ?d - door ?w ?from ?to - waypoint)
    :duration (= ?duration 5)
    :condition (and
      (at start (unlock ?d ?w ?from ?to))
      (at start (robot_at ?v ?w))
      (at start (close ?d)))
    :effect (and
      (at start (not (close ?d)))
      (at end (connected ?from ?to))
      (at end (connected ?to ?from))
      (at end (open ?d))))

  (:durative-action close_door
    :parameters (?v - robot ?d - door ?w ?from ?to - waypoint)
    :duration (= ?duration 5)
    :condition (and
      (at start (lock ?d ?w ?from ?to))
      (at start (robot_at ?v ?w))
      (at start (open ?d)))
    :effect (and
      (at start (not (open ?d)))
      (at start (not (connected ?from ?to)))
      (at start (not (connected ?to ?from)))
      (at end (close ?d))))
)
