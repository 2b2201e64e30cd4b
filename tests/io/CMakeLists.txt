# io tests are listed here as they land
