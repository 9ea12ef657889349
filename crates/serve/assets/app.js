// The page script (placeholder until the page lands).
