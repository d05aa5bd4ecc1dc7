"""Stop cases from the physical space of robot programs, a certificate, and the sweep."""
