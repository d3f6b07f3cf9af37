"""The SG unit's onboard computer: the seed paper's gyrocompass algorithm and its error equations."""
