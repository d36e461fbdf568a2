"""Natural frequencies of the flexible-joint robot along a seam (docs/model.md §11)."""
