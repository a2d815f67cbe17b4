# Integration tests: the dst binary end to end, bad-input catalogue.
