; D2 problem: a on b, f on e; goal a on b on c, f on e on d.
(define (problem blocks2_seed)
  (:domain blocks2)
  (:objects
    r1 r2 - robot
    a b c d e f - box)
  (:init
    (free r1) (free r2)
    (above a b) (namesa b) (free a)
    (namesa c) (free c)
    (above f e) (namesa e) (free f)
    (namesa d) (free d))
  (:goal (and
    (above a b) (above b c)
    (above f e) (above e d)))
)
