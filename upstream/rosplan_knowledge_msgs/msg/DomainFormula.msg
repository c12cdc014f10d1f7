# A predicate, function or operator head: name and (parameter, type) pairs.
string name
diagnostic_msgs/KeyValue[] typed_parameters
