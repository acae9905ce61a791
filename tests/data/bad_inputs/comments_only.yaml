# Bad-input case: only comments, no problem.
# (an empty document)
