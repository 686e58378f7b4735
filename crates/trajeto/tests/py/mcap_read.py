"""Reads an MCAP recording of the supervisor with the reference Python reader (mcap) and prints
the messages per topic as JSON. Usage: mcap_read.py FILE. Exits 1 if a message is not JSON with a
JSON schema, or if there is no state."""

import json
import sys

from mcap.reader import make_reader


def main(path):
    counts = {}
    with open(path, "rb") as f:
        reader = make_reader(f)
        for schema, channel, message in reader.iter_messages():
            if schema is None or schema.encoding != "jsonschema" or channel.message_encoding != "json":
                print(f"{channel.topic}: not JSON with a JSON schema")
                return 1
            json.loads(schema.data)
            json.loads(message.data)
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
    print(json.dumps(counts, sort_keys=True))
    return 0 if counts.get("/cmk/state", 0) > 0 else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
