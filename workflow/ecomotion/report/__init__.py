"""Station reports: tables (:mod:`.tables`, pandas), figures (:mod:`.figures`, matplotlib) and what the figures
draw (:mod:`.geometry`: bodies and robot as points; :mod:`.cspace`: the clearance grid of a two-joint station)."""
