# sources of this component are added by its owner
