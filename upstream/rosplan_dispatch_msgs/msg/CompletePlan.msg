# A plan as a list of actions sorted by start time.
ActionDispatch[] plan
