base: c6.yaml
