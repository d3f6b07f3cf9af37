"""Campaign records: one directory per campaign, written as it goes, readable while it grows."""
