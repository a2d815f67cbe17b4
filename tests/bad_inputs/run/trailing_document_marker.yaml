control:
  J: 0.01
---
