"""The knowledge base core (pure): instances, state, goals and metric with validated updates."""
from .base import KnowledgeBase, KnowledgeError, Query, Update

__all__ = ["KnowledgeBase", "KnowledgeError", "Update", "Query"]
