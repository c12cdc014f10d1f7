ExprComposite probability
DomainFormula[] add_effects
DomainFormula[] del_effects
DomainAssignment[] assign_effects
