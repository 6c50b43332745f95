# viewport tests
