
; Version LPG-td-1.4
; Seed 1
; Command line: /work/main/.venv/lib/python3.11/site-packages/up_lpg/lpg -o /work/main/domains/doors/domain.pddl -f /work/main/domains/doors/sim1.pddl -n 1 -seed 1 -out n1.sol 
; Problem /work/main/domains/doors/sim1.pddl
; Time 0.02
; Search time 0.02
; Parsing time 0.00
; Mutex time 0.00
; MetricValue 6.00

0.0002:   (GOTO_WAYPOINT ROBOT1 WP1 WP6) [10.0000])
10.0005:   (OPEN_DOOR ROBOT1 B WP6 WP5 WP8) [5.0000])
0.0002:   (GOTO_WAYPOINT ROBOT2 WP0 WP5) [10.0000])
15.0007:   (GOTO_WAYPOINT ROBOT2 WP5 WP8) [10.0000])
25.0010:   (GOTO_WAYPOINT ROBOT2 WP8 WP10) [10.0000])
25.0012:   (CLOSE_DOOR ROBOT1 B WP6 WP5 WP8) [5.0000])


