base: a.yaml
