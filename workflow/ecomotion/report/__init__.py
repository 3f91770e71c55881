"""Station reports: tables (pandas), figures (matplotlib) and what the figures draw.

Tables (:mod:`.tables`), figures (:mod:`.figures`) and what the figures draw (:mod:`.geometry`:
bodies and robot as points; :mod:`.cspace`: the clearance grid of a two-joint station); the run's
review page (:mod:`.review`, built of :mod:`.html`) and two results side by side (:mod:`.compare`)."""
