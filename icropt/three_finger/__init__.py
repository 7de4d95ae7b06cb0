"""Three-finger independent contact regions with a certified lower bound and a reported gap."""
