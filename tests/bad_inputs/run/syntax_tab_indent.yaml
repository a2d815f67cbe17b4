system:
	n: 3
