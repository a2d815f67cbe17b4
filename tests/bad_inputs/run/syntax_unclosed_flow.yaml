system: [1, 2
control: 3
