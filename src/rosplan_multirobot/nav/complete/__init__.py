"""Complete multi-agent path finding on graphs (pure Python): LaCAM's lazy search over
configurations driven by PIBT, so a solution is found whenever one exists.

graph.py (MapfGraph: grid cells or any undirected adjacency as integer vertices) ->
distances.py (per-goal BFS: lazily grown tables, and full rows made in numpy batches on a
goal's first use, both shared) -> pibt.py (one-step planning with
priority inheritance and swap emulation) -> lacam.py (`solve`: the search, SearchResult).
"""
from .distances import DistanceTable, DistanceTables
from .graph import GraphError, MapfGraph
from .lacam import CompleteSearchError, SearchParams, SearchResult, SearchStatus, solve

__all__ = [
    "CompleteSearchError", "DistanceTable", "DistanceTables", "GraphError", "MapfGraph",
    "SearchParams", "SearchResult", "SearchStatus", "solve",
]
