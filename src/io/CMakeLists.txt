# io layer sources are added here as they land
