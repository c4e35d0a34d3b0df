"""The ASP encodings (package data): the semantics of crossing states and operations."""
