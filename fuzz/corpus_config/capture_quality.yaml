capture_quality:
  full_size_px: 500.0
  sharpness_half: 100.0
  edge_penalty: 0.5
  edge_margin_px: 2.0
