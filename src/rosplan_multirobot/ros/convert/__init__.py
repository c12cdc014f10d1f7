"""Message <-> core conversions, one module per family of messages; no node, no topic, no parameter."""
