mission:
  profile: orbit
  herd:
    enabled: false
safety: {min_standoff_m: 8}
list: [1, 2, &a x, *a]
