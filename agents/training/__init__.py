"""Training a shared MaskablePPO policy on TopoPatrol-v0: the YAML config
(:mod:`.config`), the run (:mod:`.train`) and ``topo-train`` (:mod:`.cli`)."""
