# analysis layer sources are added here as they land
