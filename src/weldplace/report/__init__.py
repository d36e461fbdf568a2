"""Reports: a self-contained HTML page per run or study."""
