base: missing.yaml
