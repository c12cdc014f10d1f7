"""The knowledge base core (pure): instances, state, goals and metric with validated updates."""
from .base import KnowledgeBase, KnowledgeError, Update, Query

__all__ = ["KnowledgeBase", "KnowledgeError", "Update", "Query"]
