#!/usr/bin/env node
// Validates Foxglove messages against the official JSON Schemas of @foxglove/schemas with Ajv.
//
//   node tests/node/validate_foxglove_messages.js MESSAGES.jsonl
//
// Each input line is {"schema": "foxglove.<Name>", "topic": ..., "message": <the payload>}.
// Before the messages, the script checks that Ajv does refuse a broken message of each schema
// named (so a pass cannot come from a validator that accepts everything). Prints
// "ok: <count> messages" and one "<schema> <count>" line per schema; exit 1 on any failure,
// 2 on bad usage. Run by tests/foxglove_messages_match_official_schemas.rs.
"use strict";

const fs = require("fs");
const Ajv = require("ajv");
const official = require("@foxglove/schemas/jsonschema");

if (process.argv.length !== 3) {
  console.error("error: usage: validate_foxglove_messages.js MESSAGES.jsonl");
  process.exit(2);
}

const ajv = new Ajv({ allErrors: true, strict: false });
const validators = new Map();
function validatorFor(schemaName) {
  if (!validators.has(schemaName)) {
    const schema = official[schemaName.replace(/^foxglove\./, "")];
    if (!schemaName.startsWith("foxglove.") || schema === undefined) {
      throw new Error(`${schemaName} is not a schema of @foxglove/schemas`);
    }
    validators.set(schemaName, ajv.compile(schema));
  }
  return validators.get(schemaName);
}

const lines = fs.readFileSync(process.argv[2], "utf8").split("\n").filter((line) => line.length > 0);
const counts = new Map();
let failures = 0;
for (const [index, line] of lines.entries()) {
  const { schema, topic, message } = JSON.parse(line);
  const validate = validatorFor(schema);
  if (counts.get(schema) === undefined) {
    // A copy with a required field removed must fail.
    const broken = structuredClone(message);
    delete broken[Object.keys(broken)[0]];
    if (validate(broken)) {
      console.error(`${schema}: Ajv accepted a message without its field ${Object.keys(message)[0]}`);
      process.exit(1);
    }
  }
  counts.set(schema, (counts.get(schema) ?? 0) + 1);
  if (!validate(message)) {
    failures += 1;
    if (failures <= 10) {
      console.error(`line ${index + 1} (${topic}, ${schema}): ${ajv.errorsText(validate.errors)}`);
    }
  }
}
if (failures > 0) {
  console.error(`${failures} of ${lines.length} messages are invalid against @foxglove/schemas`);
  process.exit(1);
}
console.log(`ok: ${lines.length} messages`);
for (const [schema, count] of counts) {
  console.log(`${schema} ${count}`);
}
