"""Metrology of the bench's results: decision rules, uncertainty budgets, circular statistics of headings,
the seed paper as the reference method (docs/metrology.md)."""
