"""Everything that imports torch: networks, checkpoints, demonstrations, BC, A2C, evaluation."""
