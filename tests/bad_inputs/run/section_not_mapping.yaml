control: 3
