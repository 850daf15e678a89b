base: c5.yaml
