# An operator's head, effects and conditions.
DomainFormula formula
DomainFormula[] at_start_add_effects
DomainFormula[] at_start_del_effects
DomainFormula[] at_end_add_effects
DomainFormula[] at_end_del_effects
DomainAssignment[] at_start_assign_effects
DomainAssignment[] at_end_assign_effects
ProbabilisticEffect[] probabilistic_effects
DomainFormula[] at_start_simple_condition
DomainFormula[] over_all_simple_condition
DomainFormula[] at_end_simple_condition
DomainFormula[] at_start_neg_condition
DomainFormula[] over_all_neg_condition
DomainFormula[] at_end_neg_condition
DomainInequality[] at_start_comparison
DomainInequality[] at_end_comparison
DomainInequality[] over_all_comparison
