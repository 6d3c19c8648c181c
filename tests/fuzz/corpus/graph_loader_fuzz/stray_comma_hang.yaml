# nd removal (Sec. 4.1) on recorded scans.
# .1) on recorded soud
  , ground_reoud
