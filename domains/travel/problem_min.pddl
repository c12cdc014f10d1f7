; D0 problem, metric: minimize the total fuel used.
(define (problem travel_min)
  (:domain travel)
  (:objects
    wp1 wp2 wp3 wp4 - waypoint
    robot1 robot2 - robot)
  (:init
    (robot_at robot1 wp3)
    (robot_at robot2 wp2)
    (= (fuel-level robot1) 100)
    (= (fuel-level robot2) 100)
    (= (total-fuel-used) 0)
    (connected wp1 wp2) (= (fuel-required wp1 wp2) 40)
    (connected wp2 wp3) (= (fuel-required wp2 wp3) 30)
    (connected wp3 wp4) (= (fuel-required wp3 wp4) 50)
    (connected wp3 wp1) (= (fuel-required wp3 wp1) 35)
    (connected wp3 wp2) (= (fuel-required wp3 wp2) 40)
    (connected wp2 wp1) (= (fuel-required wp2 wp1) 40))
  (:goal (and
    (robot_at robot1 wp1)
    (robot_at robot2 wp3)))
  (:metric minimize (total-fuel-used))
)
