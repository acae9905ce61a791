# Bad-input case (a gains file for --gains): only this comment
