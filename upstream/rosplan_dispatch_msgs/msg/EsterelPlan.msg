# A plan's partial order: start/end nodes per action and the edges between them.
EsterelPlanNode[] nodes
EsterelPlanEdge[] edges
