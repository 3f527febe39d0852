"""Reads a brash recording with the official `mcap` Python reader (not brash's own decoding code),
validates every message against the JSON Schema its channel declares, and prints a JSON summary:
message counts and schema names per topic, and the first messages of a chosen topic with every
float written as float.hex() (exact bits), for bit-exact comparison by the Rust test.

usage: independent_reader.py RECORDING.mcap [TOPIC N]
"""
import json
import sys

import jsonschema
from mcap.reader import make_reader


def hexify(v):
    if isinstance(v, float):
        return v.hex()
    if isinstance(v, list):
        return [hexify(x) for x in v]
    if isinstance(v, dict):
        return {k: hexify(x) for k, x in v.items()}
    return v


def main():
    path = sys.argv[1]
    sample_topic = sys.argv[2] if len(sys.argv) > 2 else None
    sample_n = int(sys.argv[3]) if len(sys.argv) > 3 else 0
    counts, schemas, samples, validators = {}, {}, [], {}
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        for schema, channel, message in reader.iter_messages():
            if channel.id not in validators:
                assert schema.encoding == "jsonschema", schema.encoding
                assert channel.message_encoding == "json", channel.message_encoding
                validators[channel.id] = jsonschema.Draft202012Validator(json.loads(schema.data))
            doc = json.loads(message.data)
            validators[channel.id].validate(doc)
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
            schemas[channel.topic] = schema.name
            if channel.topic == sample_topic and len(samples) < sample_n:
                samples.append({"log_time": message.log_time, "sequence": message.sequence, "doc": hexify(doc)})
    stats = summary.statistics
    print(json.dumps({
        "counts": counts,
        "schemas": schemas,
        "statistics_message_count": stats.message_count if stats else None,
        "chunk_compression": sorted({c.compression for c in summary.chunk_indexes}),
        "metadata_names": sorted(metadata),
        "run_metadata_keys": sorted(metadata.get("brash.run", {})),
        "samples": samples,
    }))


if __name__ == "__main__":
    main()
