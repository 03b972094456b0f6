"""DP simulator nodes: vessel_plant (+ /clock), disturbances, bag_recorder."""
