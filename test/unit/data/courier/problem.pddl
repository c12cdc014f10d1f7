(define (problem courier3)
  (:domain courier)
  (:objects c1 c2 c3 - carrier
            o1 - opener
            p1 p2 p3 - package
            dock hall store lab - waypoint
            d - door)
  (:init (at c1 dock) (at c2 dock) (at c3 hall) (at o1 hall)
         (free c1) (free c2) (free c3)
         (pkg_at p1 dock) (pkg_at p2 dock) (pkg_at p3 hall)
         (link dock hall) (link hall dock) (link hall store) (link store hall)
         (door_link d hall lab) (door_link d lab hall) (switch d hall))
  (:goal (and (pkg_at p1 store) (pkg_at p2 lab) (pkg_at p3 lab))))
