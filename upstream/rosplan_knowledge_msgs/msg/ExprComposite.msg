# An expression in prefix order.
ExprBase[] tokens
