.model DM d is=1n
D1 b 0 dm
