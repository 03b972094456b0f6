"""Environmental disturbances: current, wind and waves (thesis section 2.2)."""
