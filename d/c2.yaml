base: c3.yaml
