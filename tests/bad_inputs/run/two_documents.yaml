control:
  J: 0.01
---
control:
  J: 0.1
