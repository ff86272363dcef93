"""Making specimens: packings, grain scaling, bonding, phases."""
