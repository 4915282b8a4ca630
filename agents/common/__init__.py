"""Pieces shared by every reference learning agent: one config, one buffer, one GAE, one set of networks."""
