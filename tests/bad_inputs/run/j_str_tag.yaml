# An explicit !!str tag makes a string, as YAML says (docs/workflows.md: numbers
# must be plain), not silently the number 0.01.
control:
  J: !!str 0.01
