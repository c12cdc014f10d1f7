; D3 - rovers (dispatch comparison, seed simulation 4). Untyped; :functions come before
; :predicates and recharge's effect reads ?duration, both valid PDDL 2.1.
(define (domain rover)
  (:requirements :strips :fluents :durative-actions :duration-inequalities)
  (:functions
    (battery-amount ?rover)
    (sample-amount ?rover)
    (recharge-rate ?rover)
    (battery-capacity)
    (sample-capacity))
  (:predicates
    (can-move ?from-waypoint ?to-waypoint)
    (is-visible ?objective ?waypoint)
    (is-in ?sample ?waypoint)
    (been-at ?rover ?waypoint)
    (carry ?rover ?sample)
    (at ?rover ?waypoint)
    (is-recharging-dock ?waypoint)
    (is-dropping-dock ?waypoint)
    (taken-image ?objective)
    (stored-sample ?sample)
    (objective ?objective)
    (waypoint ?waypoint)
    (sample ?sample)
    (rover ?rover))

  (:durative-action move
    :parameters (?rover ?from-waypoint ?to-waypoint)
    :duration (= ?duration 5)
    :condition (and
      (at start (rover ?rover))
      (at start (waypoint ?from-waypoint))
      (at start (waypoint ?to-waypoint))
      (over all (can-move ?from-waypoint ?to-waypoint))
      (at start (at ?rover ?from-waypoint))
      (at start (> (battery-amount ?rover) 8)))
    :effect (and
      (at start (decrease (battery-amount ?rover) 8))
      (at start (not (at ?rover ?from-waypoint)))
      (at end (at ?rover ?to-waypoint))
      (at end (been-at ?rover ?to-waypoint))))

  (:durative-action take-sample
    :parameters (?rover ?sample ?waypoint)
    :duration (= ?duration 8)
    :condition (and
      (at start (sample ?sample))
      (at start (waypoint ?waypoint))
      (at start (rover ?rover))
      (at start (>= (battery-amount ?rover) 5))
      (at start (at ?rover ?waypoint))
      (at start (is-in ?sample ?waypoint))
      (at start (< (sample-amount ?rover) (sample-capacity)))
      (over all (at ?rover ?waypoint)))
    :effect (and
      (at start (decrease (battery-amount ?rover) 5))
      (at end (not (is-in ?sample ?waypoint)))
      (at end (carry ?rover ?sample))
      (at end (increase (sample-amount ?rover) 1))))

  (:durative-action drop-sample
    :parameters (?rover ?sample ?waypoint)
    :duration (= ?duration 1)
    :condition (and
      (at start (sample ?sample))
      (at start (waypoint ?waypoint))
      (at start (rover ?rover))
      (at start (is-dropping-dock ?waypoint))
      (at start (at ?rover ?waypoint))
      (at start (carry ?rover ?sample))
      (at start (> (battery-amount ?rover) 2))
      (over all (at ?rover ?waypoint)))
    :effect (and
      (at start (decrease (battery-amount ?rover) 2))
      (at end (is-in ?sample ?waypoint))
      (at end (not (carry ?rover ?sample)))
      (at end (stored-sample ?sample))
      (at end (decrease (sample-amount ?rover) 1))))

  (:durative-action take_image
    :parameters (?rover ?objective ?waypoint)
    :duration (= ?duration 7)
    :condition (and
      (at start (objective ?objective))
      (at start (waypoint ?waypoint))
      (at start (rover ?rover))
      (at start (at ?rover ?waypoint))
      (at start (> (battery-amount ?rover) 1))
      (over all (at ?rover ?waypoint))
      (over all (is-visible ?objective ?waypoint)))
    :effect (and
      (at start (decrease (battery-amount ?rover) 1))
      (at end (taken-image ?objective))))

  (:durative-action recharge
    :parameters (?rover ?waypoint)
    :duration (= ?duration (/ (- 80 (battery-amount ?rover)) (recharge-rate ?rover)))
    :condition (and
      (at start (rover ?rover))
      (at start (waypoint ?waypoint))
      (at start (at ?rover ?waypoint))
      (at start (is-recharging-dock ?waypoint))
      (at start (< (battery-amount ?rover) 80))
      (over all (at ?rover ?waypoint)))
    :effect (and
      (at end (increase (battery-amount ?rover) (* ?duration (recharge-rate ?rover))))))
)
