// Two parameters that differ only in Unicode normalisation (issue 9 item 4: `é` precomposed and
// `e` + combining acute) are rejected on their tokens: names must be ASCII.

model_dsl::model! {
    pub model Accent {
        params { é, é }
        states { x }

        der(x) == -é * x;
    }
}

fn main() {}
