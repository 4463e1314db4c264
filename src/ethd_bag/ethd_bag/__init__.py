"""ETHD bags (pure): the topic/column schema, typestore, reader, writers."""
