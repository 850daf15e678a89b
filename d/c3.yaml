base: c4.yaml
