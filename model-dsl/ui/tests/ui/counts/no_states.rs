// A model without states is reported at its name.

model_dsl::model! {
    pub model Empty {
        params { m }
    }
}

fn main() {}
