format: monofrontier-crf-model
version: 2
bins: 1e-400
