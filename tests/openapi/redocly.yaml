# Redocly's recommended rules, all of them; api/openapi.yaml must pass with no error.
extends:
  - recommended
